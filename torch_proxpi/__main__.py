from torch_proxpi.cli import main

main()
