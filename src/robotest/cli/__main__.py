from robotest.cli import main

main()
