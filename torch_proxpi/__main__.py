from torch_proxpi.app.cli import main

main()
