"""Allows ``python -m ardrone_gcs``."""

from ardrone_gcs.cli import main

raise SystemExit(main())
