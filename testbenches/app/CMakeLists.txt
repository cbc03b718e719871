# Applications (models/app): one folder per command, and reliability (every
# command's bad input, atomic outputs, interrupts, injection, fuzzing).
foreach(command run compare sweep spice characterize redistribution reliability)
  add_subdirectory(${command})
endforeach()
