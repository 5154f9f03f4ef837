# Thin command-line tools.
