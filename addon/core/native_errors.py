"""What the add-on reports to the user rather than lets through: `matcap_native.MatcapError`
(the user's input or machine: a bad value naming its field, a file, a backend this machine
cannot give; the add-on raises its `RecipeError` for the values it checks itself) and
`matcap_native.Cancelled` (work whose Job was cancelled: the user pressed Esc). Anything else,
a plain ValueError included, is a bug: a traceback in the console, not a report."""

import matcap_native

NATIVE_ERRORS = (matcap_native.MatcapError, matcap_native.Cancelled)
# Blocks that also read or write the add-on's own files (studio lights, recipe and preset files,
# temporary files) report the system's refusal of those too.
NATIVE_OR_FILE_ERRORS = (*NATIVE_ERRORS, OSError)
# Errors whose message is for the user as it stands: the builtins the module's errors are.
_IN_OWN_WORDS = (ValueError, OSError, RuntimeError, *NATIVE_ERRORS)


def message(error: BaseException) -> str:
    """What to tell the user of `error`: a file's as "path: what went wrong" (not Python's
    "[Errno 2] … 'path'"), another native error's own words (they name the field at fault),
    and any other's with its class, for it is a bug's, whose message alone may say nothing."""
    if isinstance(error, OSError) and error.filename is not None and error.strerror:
        return f"{error.filename}: {error.strerror}"
    if isinstance(error, _IN_OWN_WORDS):
        return str(error)
    text = str(error)
    return f"{type(error).__name__}: {text}" if text else type(error).__name__
