"""Subcommands of the ``prednbv`` command line, one module each."""
