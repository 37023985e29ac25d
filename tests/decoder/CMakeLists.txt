# Tests for decoder/ (see tests/CMakeLists.txt for ae_add_test).
