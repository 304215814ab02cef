# The class catalog for sort-open-table.yaml (a cell config's rf.catalog): classes by the GTIN
# of the tags' SGTIN-96 EPCs.
classes:
  - {name: green_block, gtin: "80614141123458"}
  - {name: blue_can, gtin: "80614141123922"}
