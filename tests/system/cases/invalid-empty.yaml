# case: an empty file
# expect: 1:1 the file is empty
#   hint: a system file needs version, name and components
# nothing here
