import sys

from torch_proxpi.report.document import main

sys.exit(main())
