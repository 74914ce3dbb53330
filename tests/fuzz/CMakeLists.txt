# Fuzz targets (libFuzzer + ASan + UBSan, clang 14), label `fuzz`.
#
# In the fuzz tree (preset `fuzz`, UVP_BUILD_FUZZ=ON) every `fuzz_<name>.cpp` here becomes a
# libFuzzer binary. In the default tree one CTest test builds that tree and gives every target a
# short run over its checked-in seed corpus (corpus/<name>/), failing on any crash, leak or
# sanitizer report. Longer campaigns: tests/fuzz/run_fuzz.sh SRC SECONDS_PER_TARGET.
if(UVP_BUILD_FUZZ)
  file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
  add_custom_target(fuzz_all)
  foreach(src ${fuzz_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    # -fno-sanitize=vptr again after -fsanitize=undefined (which would turn it back on): the
    # firmware is built without RTTI, so the vptr check has no type information to use.
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize=vptr)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize=vptr)
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    add_dependencies(fuzz_all ${name})
    # Each target names its libraries in a comment line "// fuzz-libs: a b c".
    file(STRINGS ${src} libs_line REGEX "^// fuzz-libs:")
    if(libs_line)
      string(REGEX REPLACE "^// fuzz-libs:[ ]*" "" libs "${libs_line}")
      separate_arguments(libs)
      target_link_libraries(${name} PRIVATE ${libs})
    endif()
  endforeach()
elseif(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME fuzz_short_runs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${PROJECT_SOURCE_DIR} 15)
  set_tests_properties(fuzz_short_runs PROPERTIES LABELS fuzz TIMEOUT 1800 RUN_SERIAL TRUE)
endif()
