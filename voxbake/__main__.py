import sys

from voxbake.cli.main import main

sys.exit(main())
