"""Shared by the SIL (sil/), the ground tools (tools/) and the tests: the linear GEO model of seed
000 in numpy/scipy (model), the C side's names and defaults (names), a progress indicator."""
