# hilt::db — not built yet (see its issue).
