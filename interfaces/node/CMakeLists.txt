# filled in by the owner of interfaces/node
