"""``python -m rollout.jsbsim``: the console script ``rollout-jsbsim`` (:func:`rollout.jsbsim.cli.main`)."""

import sys

from .cli import main

sys.exit(main())
