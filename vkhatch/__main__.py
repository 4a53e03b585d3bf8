import sys

from vkhatch.cli import main

sys.exit(main())
