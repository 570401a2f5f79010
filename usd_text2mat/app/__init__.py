"""Layer 8, app: what users run - ``apply`` on files, ``batch``, the CLI, the HTTP service and its client."""
