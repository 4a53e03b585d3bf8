import sys

from vkhatch.app.cli import main

if __name__ == "__main__":  # not when a spawned worker process (vkhatch batch) imports this module
    sys.exit(main())
