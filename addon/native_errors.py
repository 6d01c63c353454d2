"""What `matcap_native` raises for the user's input or machine, which every caller reports
rather than lets through: ValueError (a bad value, naming its field), OSError (a file),
RuntimeError (a backend this machine cannot give: the GPU choice without an adapter) and
`matcap_native.Cancelled` (work whose Job was cancelled: the user pressed Esc)."""

import matcap_native

NATIVE_ERRORS = (ValueError, OSError, RuntimeError, matcap_native.Cancelled)
