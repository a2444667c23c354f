ks_add_test(test_sonine test_sonine.c quick)
