# expect: is empty, expected a launch file
