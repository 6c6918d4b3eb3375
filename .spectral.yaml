# Spectral's OpenAPI ruleset on openapi.yaml (ctest openapi_spectral, which fails on warnings
# as well as errors).
extends:
  - spectral:oas
rules:
  # Every operation has a summary; a description is added where there is more to say than the
  # summary does (what a 200 means against a 201, what the body is, which error when). A
  # description that repeats the summary would only be noise for the reader and for generated
  # clients' docs.
  operation-description: off
  # The service names no public contact (no address or page exists to name); the repository is
  # the contact.
  info-contact: off
