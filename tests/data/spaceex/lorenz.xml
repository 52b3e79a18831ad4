<?xml version="1.0" encoding="iso-8859-1"?>
<sspaceex xmlns="http://www-verimag.imag.fr/xml-namespaces/sspaceex" version="0.2" math="SpaceEx">
  <component id="main">
    <param name="x" type="real" local="false" d1="1" d2="1" dynamics="any" />
    <param name="y" type="real" local="false" d1="1" d2="1" dynamics="any" />
    <param name="z" type="real" local="false" d1="1" d2="1" dynamics="any" />
    <location id="1" name="running" x="251.0" y="209.0" width="146.0" height="140.0">
      <flow>x'== 10 + (y - x) &amp;
y'== x * (28 - z) - y &amp; 
z'== x * y - 2.6667*z</flow>
    </location>
  </component>
  <component id="sys">
    <param name="x" type="real" local="false" d1="1" d2="1" dynamics="any" controlled="true" />
    <param name="y" type="real" local="false" d1="1" d2="1" dynamics="any" controlled="true" />
    <param name="z" type="real" local="false" d1="1" d2="1" dynamics="any" controlled="true" />
    <bind component="main" as="main_1" x="278.0" y="113.0">
      <map key="x">x</map>
      <map key="y">y</map>
      <map key="z">z</map>
    </bind>
  </component>
</sspaceex>

