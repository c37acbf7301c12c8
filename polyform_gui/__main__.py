"""``python -m polyform_gui``: the ``polyform`` command."""

import sys

from polyform_gui.cli import main

if __name__ == "__main__":
    sys.exit(main())
