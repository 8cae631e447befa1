# Python bindings: placeholder, filled in by the Python bindings work.
