"""What `matcap_native` raises for the user's input or machine, which every caller reports
rather than lets through: ValueError (a bad value, naming its field), OSError (a file), and
RuntimeError (a backend this machine cannot give: the GPU choice without an adapter)."""

NATIVE_ERRORS = (ValueError, OSError, RuntimeError)
