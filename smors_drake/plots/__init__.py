"""Figures (matplotlib). Each function takes a path (or axes) and never sets a backend: the
command line picks a non-interactive one, library users keep theirs."""
