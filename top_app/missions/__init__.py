"""Mission and map files: schema, loading and validation with messages that name the file,
the key and the value."""
