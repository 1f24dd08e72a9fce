"""Tests of vibroopt.search and the optimise/batch workflows (a package, so that its
conftest does not shadow tests/conftest.py under the module name ``conftest``)."""
