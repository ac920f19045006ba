"""Real RoboEarth files the experiment seeds a knowledge base with (SOURCES.md: their origin and licence)."""
