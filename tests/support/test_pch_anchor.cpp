// Anchor of the unit tests' precompiled header (tests/CMakeLists.txt, target uvp_test_pch): the
// header is compiled with this file's flags, the same as every test's, and each test reuses it.
// The file itself defines nothing.
