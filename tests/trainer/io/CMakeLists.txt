rapl_add_test(NAME atomic_file_test SOURCES atomic_file_test.cc LIBS rapl_trainer_io rapl_test_support LABELS unit)
