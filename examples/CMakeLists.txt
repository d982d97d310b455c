# filled in by the owner of examples
