# Tests for pipeline/ (see tests/CMakeLists.txt for ae_add_test).
