# Tests for assets/ (see tests/CMakeLists.txt for ae_add_test).
