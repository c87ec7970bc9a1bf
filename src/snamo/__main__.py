from snamo.cli.main import main

main()
