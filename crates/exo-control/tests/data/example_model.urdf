<?xml version="1.0"?>
<!-- A stand-in model file for the motion-file tests: the example motion records its SHA-256. -->
<robot name="example_motion_model"/>
