from kartcli.cli import main

main()
