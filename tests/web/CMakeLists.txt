# Browser tests of mocap-web (being built; see docs/web.md).
