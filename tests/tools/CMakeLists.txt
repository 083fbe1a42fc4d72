# The `palletlab` command run as a user would: exit codes, messages, --help and --version.
palletlab_add_tests_in_folder(tools DEPS palletlab_tools)
