"""The ``--robot`` option the simulating commands share, and ``kt robots``."""
