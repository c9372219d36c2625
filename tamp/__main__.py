"""``python -m tamp``: the dlotamp command line."""

from tamp.cli import main

raise SystemExit(main())
