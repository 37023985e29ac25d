# Tests for render/ (see tests/CMakeLists.txt for ae_add_test).
