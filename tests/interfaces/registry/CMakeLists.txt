# tests for interfaces/registry
