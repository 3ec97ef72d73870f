<?xml version="1.0"?>
<package format="2">
  <name>sc_drake</name>
  <version>0.1.0</version>
  <description>Models of sc_drake: a 1/12-scale hydraulic excavator and its work site.</description>
  <maintainer email="dev@sc-drake.local">sc_drake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
