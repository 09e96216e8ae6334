# pgloc dataset format v1: small hand-written test drive
name: "small test drive"   
environment: synthetic
utm_zone: '32U'  # forced zone
notes: >
  name: an indented line that must not be taken as the name
licence: CC0
