# hilt::sim — not built yet (see its issue).
