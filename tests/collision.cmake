# Spectral collision operator (issue 3).
ks_add_test(test_collision_gauss2 test_collision_gauss.c quick 2 64 1e-7)
ks_add_test(test_collision_bkw2 test_collision_bkw.c quick 2 64 1e-6)
ks_add_test(test_collision_props2 test_collision_props.c quick 2 64)
ks_add_test(test_collision_props3 test_collision_props.c quick 3 32)
ks_add_test(test_collision_gauss3 test_collision_gauss.c quick 3 32 1e-4)
ks_add_test(test_collision_conv2 test_collision_conv.c quick 2 0.3)
