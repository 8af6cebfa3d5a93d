"""Where a run meets the file system: settings, discovery, sources, cache, isolation, distribution."""
