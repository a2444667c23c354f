# Spectral collision operator (issue 3).
ks_add_test(test_collision_gauss2 test_collision_gauss.c quick 2 64 1e-7)
