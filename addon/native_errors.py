"""What `matcap_native` raises for the user's input or machine, which every caller reports
rather than lets through: ValueError (a bad value, naming its field), OSError (a file),
RuntimeError (a backend this machine cannot give: the GPU choice without an adapter) and
`matcap_native.Cancelled` (work whose Job was cancelled: the user pressed Esc)."""

import matcap_native

NATIVE_ERRORS = (ValueError, OSError, RuntimeError, matcap_native.Cancelled)


def message(error: BaseException) -> str:
    """What to tell the user of `error`: a file's as "path: what went wrong" (not Python's
    "[Errno 2] … 'path'"), another native error's own words (they name the field at fault),
    and any other's with its class, for it is a bug's, whose message alone may say nothing (a
    native panic arrives as an InternalError)."""
    if isinstance(error, OSError) and error.filename is not None and error.strerror:
        return f"{error.filename}: {error.strerror}"
    if isinstance(error, NATIVE_ERRORS):
        return str(error)
    text = str(error)
    return f"{type(error).__name__}: {text}" if text else type(error).__name__
