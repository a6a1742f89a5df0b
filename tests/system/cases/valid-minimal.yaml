# case: the smallest valid system
version: 1
name: minimal
components:
  battery: {type: demo.battery}
