<ServerManagerConfiguration>
  <!-- The RAF store (docs/format.md) in ParaView: File > Open of a store's raf.json or an
       entry's meta.json shows the entry's attenuation image (vtkRAFStoreReader), and
       File > Save Data of a RayAttenuation output writes a store (vtkRAFStoreWriter). -->
  <ProxyGroup name="sources">
    <RAFStoreReaderProxy name="RAFStoreReader"
                 class="vtkRAFStoreReader"
                 label="RAF Store Reader">
      <Documentation
        short_help="Reads one entry of a RAF store as a 2D attenuation image."
        long_help="Opens a RAF store (its raf.json) or one entry (its meta.json) in any encoding (float32, png16, png8, gmm, gmm-fixed, kde, png16-log, png-light, png-depth) and outputs the entry as the RayAttenuation filter does: point arrays attenuation (N components), transmittance, and the optional channels and ground truth the entry holds, rows bottom to top, with the entry's bin range, camera and opacity as field data.">
        The reader follows the animation time through the times of the store's entries of the
        chosen view, unless TimeStep names a time step.
      </Documentation>

      <StringVectorProperty name="FileName"
                            animateable="0"
                            command="SetFileName"
                            number_of_elements="1"
                            panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>raf.json of a store, or meta.json of an entry.</Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="View" command="SetView"
                         number_of_elements="1" default_values="-1">
        <Documentation>The view to read; -1 is the lowest view the store holds.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="TimeStep" command="SetTimeStep"
                         number_of_elements="1" default_values="-1">
        <Documentation>The store time step to read; -1 follows the animation time.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ReadGroundTruth" command="SetReadGroundTruth"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Also output ground_truth_rgb and ground_truth_transmittance when the entry has a ground truth.</Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="TimestepValues"
                            information_only="1"
                            repeatable="1">
        <TimeStepsInformationHelper/>
        <Documentation>The times of the entries of the chosen view.</Documentation>
      </DoubleVectorProperty>

      <Hints>
        <ReaderFactory filename_patterns="raf.json meta.json"
                       file_description="RAF store (raf.json) or entry (meta.json)"/>
      </Hints>
    </RAFStoreReaderProxy>
  </ProxyGroup>

  <ProxyGroup name="writers">
    <WriterProxy name="RAFStoreWriter"
                 class="vtkRAFStoreWriter"
                 label="RAF Store Writer"
                 supports_parallel="1">
      <Documentation
        short_help="Writes a RayAttenuation image as an entry of a RAF store."
        long_help="Writes the RAF output of the RayAttenuation filter (or a RAF store reader's output) as a store entry in the chosen encoding, atomically. Under MPI the rows of every process are gathered to process 0, which writes.">
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData"/>
        </DataTypeDomain>
        <Documentation>A RAF image (point arrays attenuation and transmittance, RAF field data).</Documentation>
      </InputProperty>

      <StringVectorProperty name="FileName" command="SetFileName"
                            number_of_elements="1" panel_visibility="never">
        <Documentation>The store directory (NAME.raf).</Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="Encoding" command="SetEncoding"
                         number_of_elements="1" default_values="8">
        <EnumerationDomain name="enum">
          <Entry value="0" text="float32 (lossless)"/>
          <Entry value="1" text="png16"/>
          <Entry value="2" text="png8"/>
          <Entry value="3" text="gmm"/>
          <Entry value="4" text="gmm-fixed"/>
          <Entry value="5" text="kde"/>
          <Entry value="6" text="png16-log (compact, survives modulation)"/>
          <Entry value="7" text="png-light"/>
          <Entry value="8" text="png-depth (default: most compact without depth channels, survives modulation)"/>
        </EnumerationDomain>
        <Documentation>How the payloads are stored (docs/format.md, "Encodings"). The default, png-depth (Python/raf/options.json), is 16.0x-111.5x smaller than float32 on the real volumes at the default zlib level 6 (Benchmarks/exploration/results/compact_png_depth_level6.json) and within 2/255 of it under opacity factors 0.2-2; float32 is lossless.</Documentation>
      </IntVectorProperty>

      <StringVectorProperty name="EncodingParameters" command="SetEncodingParameters"
                            number_of_elements="1" default_values="">
        <Documentation>The encoding's parameters as a JSON object, e.g. {"estimates": 8} for kde or {"components": 4} for gmm; empty for the defaults.</Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="TimeStep" command="SetTimeStep"
                         number_of_elements="1" default_values="-1">
        <Documentation>The entry's time step; -1 numbers it by the input's time among its time steps.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="View" command="SetView"
                         number_of_elements="1" default_values="0">
        <Documentation>The entry's view number.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="Append" command="SetAppend"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Add the entry to an existing store (created when missing) instead of writing a new store.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="Overwrite" command="SetOverwrite"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Replace an existing store (never a path that is not a store).</Documentation>
      </IntVectorProperty>

      <StringVectorProperty name="ArrayName" command="SetArrayName"
                            number_of_elements="1" default_values="">
        <Documentation>Name of the binned scalar, recorded in the metadata (optional).</Documentation>
      </StringVectorProperty>

      <Hints>
        <WriterFactory extensions="raf" file_description="RAF store"/>
      </Hints>
    </WriterProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
