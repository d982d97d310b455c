# tests for interfaces/ipc
