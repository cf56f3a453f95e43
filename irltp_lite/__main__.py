"""`python -m irltp_lite` runs the `irltp` command."""

from irltp_lite.cli import main

raise SystemExit(main())
