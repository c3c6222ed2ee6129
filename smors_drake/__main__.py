import sys

from smors_drake.cli import main

sys.exit(main())
