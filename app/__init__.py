"""The command line and the pygame front end (the only package that touches screen, keyboard and clock)."""
