# filled in by the owner of orchestration
