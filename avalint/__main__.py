from avalint.cli import main

main()
