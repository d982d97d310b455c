# tests for interfaces/node
