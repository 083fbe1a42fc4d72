palletlab_add_tests_in_folder(tools SLOW run recognize DEPS palletlab_tools)
