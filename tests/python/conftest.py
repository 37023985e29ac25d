"""pytest settings for the module's tests: the `slow` mark selects the cases
ctest runs with the slow label (tests/python/CMakeLists.txt)."""


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long cases, run with ctest's slow label")
