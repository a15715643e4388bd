# hilt::estimation — not built yet (see its issue).
