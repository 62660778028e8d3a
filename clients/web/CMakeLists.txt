# mocap-web: the browser viewer (being built; see docs/web.md).
