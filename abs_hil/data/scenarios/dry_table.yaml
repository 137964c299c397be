# The paper's aircraft and touchdown (every key not set here takes its default, the paper's value,
# but for the low-speed dropout: the industry's 10 kt, not the paper's 0.1 m/s)
# on dry asphalt given as a table of test points (tables/burckhardt_dry.csv: Burckhardt's dry
# asphalt sampled every 0.02 of slip to 0.3), interpolated by the shape-preserving cubic; its peak
# lambda* = 0.18, mu* = 1.169 is the table's (docs/surfaces/tables.md). Compare dry.yaml.
name: dry_table

tire:
  model: table
  table:
    csv_path: tables/burckhardt_dry.csv     # relative to this file
