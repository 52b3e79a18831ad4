<?xml version="1.0" encoding="UTF-8"?>
<sspaceex xmlns="http://www-verimag.imag.fr/xml-namespaces/sspaceex" version="0.2" math="SpaceEx">
  <component id="vanderpol_template">
    <param name="x" type="real" local="false" d1="1" d2="1" dynamics="any" />
    <param name="y" type="real" local="false" d1="1" d2="1" dynamics="any" />
    <param name="mu" type="real" local="false" d1="1" d2="1" dynamics="const" />
    <location id="1" name="always" x="174.5" y="225.5" width="135.0" height="73.0">
      <flow>x' == y &amp; y' == mu*(1-x^2)*y-x</flow>
    </location>
  </component>
  <component id="system">
    <note>A model of the van der Pol oscillator.
Variables: x,y</note>
    <param name="x" type="real" local="false" d1="1" d2="1" dynamics="any" controlled="true" />
    <param name="y" type="real" local="false" d1="1" d2="1" dynamics="any" controlled="true" />
    <bind component="vanderpol_template" as="vanderpol" x="238.0" y="106.0">
      <map key="x">x</map>
      <map key="y">y</map>
      <map key="mu">1</map>
    </bind>
  </component>
</sspaceex>

