"""``python -m torch_proxpi.pool OUT BLOCK [BLOCK ...]``, the documented command; the code is torch_proxpi/app/pool.py."""
from torch_proxpi.app.pool import main

if __name__ == "__main__":
    main()
