# hilt::procedures — not built yet (see its issue).
