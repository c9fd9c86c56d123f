"""The ``dermis`` command line: one module per command group, assembled in :mod:`dermis.cli.main`."""
