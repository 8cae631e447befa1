# Packaging: placeholder, filled in by the Debian package work.
