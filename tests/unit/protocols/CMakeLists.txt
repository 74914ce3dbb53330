uvp_add_unit_test(test_protocols test_codec.cpp test_e2e.cpp test_dbc.cpp
  LIBS uvp_protocols uvp_protocols_dbc)
# The DBC agreement test reads the checked-in file from the source tree.
target_compile_definitions(test_protocols PRIVATE
  UVP_CHECKED_IN_DBC="${PROJECT_SOURCE_DIR}/protocols/uvp.dbc")
