# hilt::turntable — not built yet (see its issue).
