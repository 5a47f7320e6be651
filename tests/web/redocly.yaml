# redocly lint of proto/openapi.yaml (ctest: openapi_lint): the recommended rules, nothing sent
# anywhere.
extends:
  - recommended
telemetry: off
