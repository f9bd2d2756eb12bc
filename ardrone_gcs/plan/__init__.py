"""Flight plans and tag tables: YAML in, validated dataclasses out."""
