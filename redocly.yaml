# Redocly CLI's lint of openapi.yaml (ctest openapi_redocly): the recommended rules with every
# warning raised to an error, so the contract stays at 0 errors and 0 warnings. Examples are
# validated as Redocly does by default: a property an example has and its schema does not
# declare is a problem (generated clients would drop it).
extends:
  - recommended-strict
