# The bluedart CLI (local mode now; the remote client library arrives with the service).
