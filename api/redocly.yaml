# Redocly CLI's rules for api/openapi.yaml (api/lint.sh): the recommended set with every
# warning an error, so that what a code generator would trip over fails CI.
extends:
  - recommended-strict
