import sys

from encoder_ctrl.cli import main

sys.exit(main())
