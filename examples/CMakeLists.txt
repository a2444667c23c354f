# Library examples: each is built against the public headers only and run as
# a quick test that checks its result against an independent value.
add_executable(example_sonine_steady sonine_steady.c)
ks_target_flags(example_sonine_steady)
# It needs only the core API; in the full build it links kinsolve::kinsolve
# (which brings the core) so that it builds while parts of the core still
# call the output layer (see tests/layer_check.sh).
if(TARGET kinsolve)
  target_link_libraries(example_sonine_steady PRIVATE kinsolve::kinsolve m)
else()
  target_link_libraries(example_sonine_steady PRIVATE kinsolve::kinsolve_core m)
endif()
if(TARGET kinsolve_cli)
  set(_ks_ref $<TARGET_FILE:kinsolve_cli>)
else()
  set(_ks_ref -)
endif()
add_test(NAME example_sonine_steady
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_example.sh $<TARGET_FILE:example_sonine_steady> ${_ks_ref})
set_tests_properties(example_sonine_steady PROPERTIES LABELS quick)
